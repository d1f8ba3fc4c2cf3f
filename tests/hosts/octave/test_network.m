function test_network()
% TEST_NETWORK  A network built from primitives through the MEX layer: the 1-DoF base model
%   (mass, spring, dashpot against a fixed barrier) against the damped oscillator in closed form,
%   and against the same model from mrc_model_build; series and peaks as MATLAB arrays.
M = 873; k = 344150; c = 2427; v0 = 35 / 3.6;
net = mrc_net_create();
cleanup = onCleanup(@() mrc_net_free(net));
barrier = mrc_net_add_fixed(net, 0);
car = mrc_net_add_mass(net, M, 0, v0);
spring = mrc_net_add_spring(net, car, barrier, k);
mrc_net_add_dashpot(net, car, barrier, c);
mrc_net_finalize(net);
expect_close([barrier car spring], [1 2 1], 0, 0, 'node and element numbers from 1');
info = mrc_net_info(net);
if ~strcmp(info.node_kind{car}, 'mass') || ~strcmp(info.element_kind{spring}, 'spring')
  error('test:network', 'net_info kinds wrong');
end
r = mrc_sim_run(net, 't_end', 0.2, 'sample_dt', 1e-3, 'rtol', 1e-10, 'atol', 1e-13);

% x(t) = v0/wd exp(-zeta w t) sin(wd t); the crush peaks where tan(wd t) = wd/(zeta w).
w = sqrt(k / M); zeta = c / (2 * sqrt(k * M)); wd = w * sqrt(1 - zeta^2);
x = @(t) v0 / wd * exp(-zeta * w * t) .* sin(wd * t);
v = @(t) v0 * exp(-zeta * w * t) .* (cos(wd * t) - zeta * w / wd * sin(wd * t));
t_peak = atan(wd / (zeta * w)) / wd;
expect_close(r.peaks.node_max_x.value(car), x(t_peak), 1e-9, 0, 'max crush');
expect_close(r.peaks.node_max_x.time(car), t_peak, 1e-6, 0, 'time of the max crush');
expect_close(r.x(:, car), x(r.t), 0, 1e-8, 'crush series');
expect_close(r.v(:, car), v(r.t), 0, 1e-7, 'velocity series');
expect_close(r.a(:, car), -(k * x(r.t) + c * v(r.t)) / M, 0, 1e-5, 'acceleration series');
expect_close(r.x(:, barrier), zeros(size(r.t)), 0, 0, 'fixed node');
expect_close(r.force(:, spring), k * x(r.t), 0, 1e-2, 'spring force series');
if size(r.x, 2) ~= 2 || size(r.force, 2) ~= 2 || ~all(isnan(r.mra_z(:)))
  error('test:network', 'series shapes: x %dx%d, force %dx%d', size(r.x), size(r.force));
end

% The same model built by the library: the same peaks.
base = mrc_model_build('1dof_base', 'speed', v0);
cleanup2 = onCleanup(@() mrc_net_free(base));
rb = mrc_sim_run(base, 't_end', 0.2, 'sample_dt', 0, 'rtol', 1e-10, 'atol', 1e-13);
occ = mrc_model_role('1dof_base', 'occupant');
expect_close(rb.peaks.node_max_x.value(occ), r.peaks.node_max_x.value(car), 1e-12, 0, 'model vs primitives');
expect_close(rb.peaks.node_max_abs_a.value(occ), r.peaks.node_max_abs_a.value(car), 1e-12, 0, ...
             'model vs primitives, deceleration');
if ~isempty(rb.t)
  error('test:network', 'sample_dt = 0 stored %d samples', numel(rb.t));
end

% An MRA element from a device handle: its count and parameters are the element's.
dev = mrc_mra_create();
cleanup3 = onCleanup(@() mrc_mra_free(dev));
mrc_mra_set(dev, 'k1', 750);
net2 = mrc_net_create();
cleanup4 = onCleanup(@() mrc_net_free(net2));
b2 = mrc_net_add_fixed(net2);
m2 = mrc_net_add_mass(net2, M, 0, v0);
mrc_net_add_spring(net2, m2, b2, k);
e = mrc_net_add_mra(net2, m2, b2, dev, 2);
mrc_net_finalize(net2);
expect_close(mrc_net_get_mra_param(net2, e, 'k1'), 750, 0, 0, 'element parameter from the device');
info2 = mrc_net_info(net2);
expect_close(info2.mra_count(e), 2, 0, 0, 'devices in the element');
mrc_net_set_voltage(net2, e, [0 0; 0.01 2.25]);
r2 = mrc_sim_run(net2, 't_end', 0.05, 'method', 'rk45_hyst', 'sample_dt', 1e-3);
expect_close(r2.mra_voltage(r2.t >= 0.01, e), 2.25, 0, 0, 'scheduled voltage after the ramp');
expect_close(r2.mra_voltage(r2.t <= 0.01, e), 225 * r2.t(r2.t <= 0.01), 1e-12, 1e-12, 'the ramp');
% every one of the eight models builds with options from a struct, and the options reach it
names = mrc_model_names();
expect_close(numel(names), 8, 0, 0, 'number of models');
for k = 1:numel(names)
  mnet = mrc_model_build(names{k}, struct('speed', 10, 'voltage', 1, 'mra_count', 3));
  mr = mrc_sim_run(mnet, 't_end', 0.002, 'sample_dt', 1e-3, 'method', 'rk45_hyst');
  occ = mrc_model_role(names{k}, 'occupant');
  minfo = mrc_net_info(mnet);
  mrc_net_free(mnet);
  expect_close(mr.v(1, occ), 10, 0, 0, [names{k} ': initial speed of the occupant']);
  has_mra = isempty(strfind(names{k}, '_base'));
  expect_close(sum(minfo.mra_count), 3 * has_mra, 0, 0, [names{k} ': MRA devices']);
end
printf('test_network: ok\n');
end
