function test_controller()
% TEST_CONTROLLER  Voltage controllers as MATLAB function handles: a constant controller gives
%   the constant-voltage run; a state-feedback controller sees every node's position and velocity
%   in node order (the commanded-voltage series equals the law applied to the velocity series);
%   an error inside, a bad return value or a call on the running network ends the run with
%   mrcrash:MRC_ERR_CALLBACK and says why, and the network stays usable.
opts = {'method', 'rk45_hyst', 'rtol', 1e-9, 'atol', 1e-12, 't_end', 0.3, 'sample_dt', 1e-3};
model = '1dof_integrated';
net = mrc_model_build(model, 'speed', 35 / 3.6, 'u0', 0);
cleanup = onCleanup(@() mrc_net_free(net));
mra = mrc_model_role(model, 'mra');
car = mrc_model_role(model, 'occupant');
ref = mrc_sim_run(net, opts{:});

mrc_net_set_voltage(net, mra, @(t, x, v) 2.25);
r = mrc_sim_run(net, opts{:});
expect_close(r.peaks.node_max_x.value(car), ref.peaks.node_max_x.value(car), 1e-12, 0, ...
             'constant controller vs constant voltage');

% v_cmd = 0.25 * (velocity of the car), clipped at 0: a law of the state
law = @(t, x, v) max(0, 0.25 * v(car));
mrc_net_set_voltage(net, mra, law);
r = mrc_sim_run(net, opts{:});
expect_close(r.mra_voltage(:, mra), max(0, 0.25 * r.v(:, car)), 1e-9, 1e-12, ...
             'commanded voltage = the law of the velocity series');
if abs(r.peaks.node_max_x.value(car) - ref.peaks.node_max_x.value(car)) < 1e-6
  error('test:controller', 'the state-feedback controller did not change the run');
end

% the controller sees every node (barrier first, at rest) and the run's time
global seen;
seen = [];
mrc_net_set_voltage(net, mra, @recording_controller);
mrc_sim_run(net, opts{:});
expect_close(size(seen, 2), 4, 0, 0, 'columns recorded (t, n, x_barrier, v_barrier)');
expect_close(seen(:, 2), 2, 0, 0, 'nodes passed to the controller');
expect_close(seen(:, 3:4), 0, 0, 0, 'barrier position and velocity');
if min(seen(:, 1)) < 0 || max(seen(:, 1)) > 0.3
  error('test:controller', 'controller called at t in [%g, %g], outside the run', min(seen(:, 1)), max(seen(:, 1)));
end

% an error inside becomes the run's error, with the controller's identifier and message
mrc_net_set_voltage(net, mra, @(t, x, v) error('user:boom', 'boom at %g', t));
expect_error(@() mrc_sim_run(net, opts{:}), 'mrcrash:MRC_ERR_CALLBACK', 'user:boom: boom at 0', ...
             'error inside a controller');
mrc_net_set_voltage(net, mra, @(t, x, v) 'volts');
expect_error(@() mrc_sim_run(net, opts{:}), 'mrcrash:MRC_ERR_CALLBACK', 'one real number', ...
             'controller returning text');
mrc_net_set_voltage(net, mra, @(t, x, v) -1);
expect_error(@() mrc_sim_run(net, opts{:}), 'mrcrash:MRC_ERR_CALLBACK', 'commanded -1 V', 'negative voltage');
mrc_net_set_voltage(net, mra, @(t, x, v) free_and_return(net));
expect_error(@() mrc_sim_run(net, opts{:}), 'mrcrash:MRC_ERR_CALLBACK', 'MRC_ERR_STATE.*running', ...
             'controller freeing its own network');

% the network is intact: back to a constant voltage, the first run again
mrc_net_set_voltage(net, mra, 2.25);
r = mrc_sim_run(net, opts{:});
expect_close(r.peaks.node_max_x.value(car), ref.peaks.node_max_x.value(car), 0, 0, 'run after failures');
printf('test_controller: ok\n');
end

function volts = recording_controller(t, x, v)
global seen;
seen(end + 1, :) = [t, numel(x), x(1), v(1)];
volts = 2.25;
end

function volts = free_and_return(net)
mrc_net_free(net);
volts = 2.25;
end
