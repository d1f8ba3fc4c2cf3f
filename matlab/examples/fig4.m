function varargout = fig4(varargin)
% FIG4  The paper's Fig. 4: the MRA's characterisation loops, computed through the MEX layer.
%   fig4() drives a device with Table 2 parameters by the stroke x(t) = 0.015 sin(2 pi 2.5 t) m at
%   0, 0.75, 1.5 and 2.25 V through mrc_mra_advance at a host step of 1e-4 s (the exact stroke and
%   rate at each step's end), as examples/mra_characterize.c does, and draws the settled (third)
%   cycle: force against time, against displacement and against velocity (Fig. 4a-c).
%   fig4(file) also saves the figure (e.g. 'fig4.png'); fig4('noplot') only computes.
%   data = fig4(...) returns, per voltage, the samples of the third cycle (t, x, xdot, F) and its
%   peak forces and dissipated energy (force_max, force_min in N; energy_per_cycle in J), the
%   numbers mra_characterize --csv prints.
%   Run from the repository with the MEX file on the path, e.g.
%     octave --eval "addpath('matlab', 'matlab/examples', 'build/matlab'); fig4('fig4.png')"
amplitude = 0.015;  % m
frequency = 2.5;    % Hz
host_step = 1e-4;   % s
cycles = 4;         % cycle 3 is reported, cycle 4 shows it has settled
reported = 3;
volts = [0 0.75 1.5 2.25];
per_cycle = round(1 / frequency / host_step);
w = 2 * pi * frequency;
data = struct('volts', {}, 't', {}, 'x', {}, 'xdot', {}, 'F', {}, 'force_max', {}, ...
              'force_min', {}, 'energy_per_cycle', {});
for k = 1:numel(volts)
  m = mrc_mra_create();
  cleanup = onCleanup(@() mrc_mra_free(m));
  mrc_mra_set_voltage(m, volts(k));
  mrc_mra_reset(m);
  mrc_mra_set_stroke(m, 0, amplitude * w);
  e_start = 0;
  for c = 1:cycles
    t = host_step * ((c - 1) * per_cycle + (1:per_cycle)');
    x = amplitude * sin(w * t);
    xdot = amplitude * w * cos(w * t);
    F = mrc_mra_advance(m, host_step, x, xdot);
    info = mrc_mra_info(m);
    if c == reported
      data(k) = struct('volts', volts(k), 't', t, 'x', x, 'xdot', xdot, 'F', F, ...
                       'force_max', max(F), 'force_min', min(F), ...
                       'energy_per_cycle', info.energy - e_start);
    end
    e_start = info.energy;
  end
  clear cleanup;
end
if nargin < 1 || ~strcmp(varargin{1}, 'noplot')
  draw(data);
  if nargin >= 1
    print(gcf, varargin{1}, '-dpng');
  end
end
if nargout > 0
  varargout{1} = data;
end
end

function draw(data)
figure('name', 'Fig. 4: MRA characterisation, 1.5 cm at 2.5 Hz');
labels = arrayfun(@(d) sprintf('%g V', d.volts), data, 'UniformOutput', false);
axes_of = {'t', 'time (s)', 1; 'x', 'displacement (mm)', 1e3; 'xdot', 'velocity (m/s)', 1};
for p = 1:3
  subplot(1, 3, p);
  hold on;
  for k = 1:numel(data)
    plot(data(k).(axes_of{p, 1}) * axes_of{p, 3}, data(k).F / 1e3);
  end
  hold off;
  grid on;
  xlabel(axes_of{p, 2});
  ylabel('force (kN)');
  if p == 1
    legend(labels, 'location', 'south');
  end
end
end
