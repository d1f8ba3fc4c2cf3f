function varargout = table7_csv()
% TABLE7_CSV  The paper's Table 7 in the consistent setting, computed through the MEX layer.
%   table7_csv() prints exactly the header and the `consistent` rows of `table7 --csv` (the C
%   program in examples/): the maximum displacement (m) and deceleration (g) of the vehicle in
%   the three 1-DoF models at 35, 45, 65 and 85 km/h with 2.25 V, then the integrated model's
%   MRA force peak per device at 85 km/h, each with the paper's value. Every number comes from a
%   crash run made here: the model built with u(0) = 0 (the voltage switched on at impact) and
%   the paper's other values, run over 1 s with the hysteresis-exact method at rtol 1e-9 and
%   atol 1e-12, peaks located by the library. rows = table7_csv() also returns the rows as a
%   struct array (model, kmh, quantity, unit, computed, paper) at full precision.
%   Run from the repository with the MEX file on the path, e.g.
%     octave --eval "addpath('matlab', 'matlab/examples', 'build/matlab'); table7_csv"
models = {'1dof_base', '1dof_integrated', '1dof_extended'};
speeds = [35 45 65 85];
volts = 2.25;
g = 9.81;  % m/s^2, the value that reproduces the paper's decelerations
paper_x = [0.4407 0.5666 0.8185 1.0703; 0.3637 0.4665 0.6722 0.8779; 1.2566 1.6031 2.2962 2.9893];
paper_g = [17.8851 22.9952 33.2153 43.4354; 16.269 20.9468 30.3027 39.6588; ...
           4.7084 6.1078 8.907 11.7063];
peaks = cell(numel(models), numel(speeds));
for i = 1:numel(models)
  for k = 1:numel(speeds)
    peaks{i, k} = run_peaks(models{i}, speeds(k), volts, g);
  end
end
rows = struct('model', {}, 'kmh', {}, 'quantity', {}, 'unit', {}, 'computed', {}, 'paper', {});
blocks = {'max_displacement', 'm', paper_x; 'max_deceleration', 'g', paper_g};
for b = 1:size(blocks, 1)
  for i = 1:numel(models)
    for k = 1:numel(speeds)
      rows(end + 1) = row(models{i}, speeds(k), blocks{b, 1}, blocks{b, 2}, ...
                          peaks{i, k}.(blocks{b, 1}), blocks{b, 3}(i, k)); %#ok<AGROW>
    end
  end
end
rows(end + 1) = row('1dof_integrated', 85, 'mra_force_max', 'N', peaks{2, 4}.mra_force_max, 59e3);
printf_rows(rows, volts);
if nargout > 0
  varargout{1} = rows;
end
end

function p = run_peaks(model, kmh, volts, g)
% The peaks of one crash run of the consistent setting (examples/common/settings.c, runs.c).
net = mrc_model_build(model, 'speed', kmh / 3.6, 'voltage', volts, 'u0', 0);
cleanup = onCleanup(@() mrc_net_free(net));
r = mrc_sim_run(net, 'method', 'rk45_hyst', 'rtol', 1e-9, 'atol', 1e-12, 't_end', 1.0, ...
                'sample_dt', 0);
occ = mrc_model_role(model, 'occupant');
p.max_displacement = r.peaks.node_max_x.value(occ);
p.max_deceleration = r.peaks.node_max_abs_a.value(occ) / g;
p.mra_force_max = NaN;
if ~strcmp(model, '1dof_base')
  mra = mrc_model_role(model, 'mra');
  info = mrc_net_info(net);
  p.mra_force_max = r.peaks.elem_max_abs_f.value(mra) / info.mra_count(mra);
end
end

function r = row(model, kmh, quantity, unit, computed, paper)
r = struct('model', model, 'kmh', kmh, 'quantity', quantity, 'unit', unit, ...
           'computed', computed, 'paper', paper);
end

function printf_rows(rows, volts)
% The C program's CSV: ten significant digits (%.10g), the same columns.
fprintf('table,model,velocity_kmh,voltage_V,quantity,unit,setting,computed,paper\n');
for r = rows
  fprintf('7,%s,%.10g,%.10g,%s,%s,consistent,%.10g,%.10g\n', r.model, r.kmh, volts, r.quantity, ...
          r.unit, r.computed, r.paper);
end
end
