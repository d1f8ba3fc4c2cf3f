function test_errors()
% TEST_ERRORS  Failures become MATLAB errors: library statuses as mrcrash:<STATUS_NAME> with the
%   library's message; wrong argument counts and types, closed and foreign handles and NaN
%   options as errors naming the argument; and the objects stay usable afterwards.
m = mrc_mra_create();
net = mrc_net_create();
cleanup = onCleanup(@() cellfun(@(f) f(), {@() mrc_mra_free(m), @() mrc_net_free(net)}));

% library statuses, identifier and message from the library
expect_error(@() mrc_mra_set(m, 'c0a', -1), 'mrcrash:MRC_ERR_VALUE', 'c0a = -1 must be >= 0', 'negative c0a');
expect_error(@() mrc_mra_advance(m, -1e-3, 0.01, 0), 'mrcrash:MRC_ERR_ARG', 'step 1', 'negative dt');
expect_error(@() mrc_mra_set_voltage(m, -2), 'mrcrash:MRC_ERR_VALUE', '-2 V must be finite and >= 0', 'negative voltage');
barrier = mrc_net_add_fixed(net);
car = mrc_net_add_mass(net, 873, 0, 10);
expect_error(@() mrc_net_add_spring(net, car, car, 1e5), 'mrcrash:MRC_ERR_SELF_LOOP', 'itself', 'self loop');
expect_error(@() mrc_net_add_spring(net, car, 9, 1e5), 'mrcrash:MRC_ERR_NODE', 'unknown node', 'unknown node');
expect_error(@() mrc_net_add_mass(net, 0), 'mrcrash:MRC_ERR_MASS', 'mass', 'zero mass');
expect_error(@() mrc_net_add_dashpot(net, car, barrier, -3), 'mrcrash:MRC_ERR_COEF', 'damping c = -3', 'negative c');
expect_error(@() mrc_sim_run(net), 'mrcrash:MRC_ERR_STATE', 'finalised', 'run before finalize');
expect_error(@() mrc_model_build('3dof_base'), 'mrcrash:MRC_ERR_MODEL', '3dof_base', 'unknown model');
expect_error(@() mrc_model_build('1dof_base', 'speed', -1), 'mrcrash:MRC_ERR_VALUE', 'physical range', 'negative speed');
expect_error(@() mrc_model_role('1dof_base', 'mra'), 'mrcrash:MRC_ERR_MODEL', 'model role', 'base model has no MRA');

% bad input found by the gateway, naming the argument or option
expect_error(@() mrc_mra_set(m, 'c0a'), 'mrcrash:MRC_ERR_ARG', 'expected \(mra, name, value\), got 2', 'count');
expect_error(@() mrc_mra_set(m, 'c0a', 'x'), 'mrcrash:MRC_ERR_ARG', 'argument 3 \(value\)', 'type');
expect_error(@() mrc_mra_set(m, 'c0a', [1 2]), 'mrcrash:MRC_ERR_ARG', 'argument 3 \(value\)', 'not scalar');
expect_error(@() mrc_mra_set(m, 'c0a', NaN), 'mrcrash:MRC_ERR_VALUE', 'value \(argument 3\) is NaN', 'NaN');
expect_error(@() mrc_mra_set(m, 'c9', 1), 'mrcrash:MRC_ERR_ARG', 'argument 2 \(name\).*c9', 'unknown name');
expect_error(@() mrc_mra_advance(m, 1e-3, [0.01 NaN], [0 0]), 'mrcrash:MRC_ERR_VALUE', 'd.*entry 2', 'NaN stroke');
expect_error(@() mrc_net_add_spring(net, 1.5, barrier, 1), 'mrcrash:MRC_ERR_ARG', 'argument 2 \(a\)', 'fraction');
expect_error(@() mrc_model_build('1dof_base', 'speed', NaN), 'mrcrash:MRC_ERR_VALUE', 'opts.speed is NaN', 'NaN option');
expect_error(@() mrc_model_build('1dof_base', 'spead', 9), 'mrcrash:MRC_ERR_ARG', 'opts.spead is not an option', 'typo');
expect_error(@() mrc_model_build('1dof_base', 'voltage', 'high'), 'mrcrash:MRC_ERR_ARG', 'opts.voltage', 'text option');
expect_error(@() mrc_model_build(1), 'mrcrash:MRC_ERR_ARG', 'argument 1 \(model\)', 'model as a number');
base = mrc_model_build('1dof_base');
expect_error(@() mrc_sim_run(base, 't_end', NaN), 'mrcrash:MRC_ERR_VALUE', 'opts.t_end is NaN', 'NaN t_end');
expect_error(@() mrc_sim_run(base, 'method', 'euler'), 'mrcrash:MRC_ERR_VALUE', 'opts.method', 'method');
expect_error(@() mrc_sim_run(base, 'peaks', {'max_speed'}), 'mrcrash:MRC_ERR_VALUE', 'opts.peaks', 'peak name');
expect_error(@() mrc_sim_run(base, 3), 'mrcrash:MRC_ERR_ARG', 'argument 2 \(opts\)', 'options not a struct');
expect_error(@() mrcrash_mex('no_such_command'), 'mrcrash:MRC_ERR_ARG', 'unknown command', 'command');
expect_error(@() mrcrash_mex(), 'mrcrash:MRC_ERR_ARG', 'command name', 'no command');

% handles: the wrong kind, made up, closed
expect_error(@() mrc_mra_get(net, 'c0a'), 'mrcrash:MRC_ERR_ARG', 'argument 1 \(mra\) is a network handle', 'kind');
expect_error(@() mrc_net_finalize(m), 'mrcrash:MRC_ERR_ARG', 'argument 1 \(net\) is a MRA device handle|MRA device handle', 'kind');
expect_error(@() mrc_mra_get(uint64(987654321), 'c0a'), 'mrcrash:MRC_ERR_ARG', 'not a live handle', 'made up');
expect_error(@() mrc_mra_get(1, 'c0a'), 'mrcrash:MRC_ERR_ARG', 'must be an mrcrash handle', 'double');
expect_error(@() mrc_net_add_mra(net, car, barrier, 'dev'), 'mrcrash:MRC_ERR_ARG', 'argument 4 \(mra\)', 'text');
mrc_net_free(base);
expect_error(@() mrc_sim_run(base), 'mrcrash:MRC_ERR_ARG', 'argument 1 \(net\) is not a live handle', 'closed');
expect_error(@() mrc_net_free(base), 'mrcrash:MRC_ERR_ARG', 'not a live handle', 'double free');
expect_error(@() mrc_model_build('1dof_integrated', 'mra', base), 'mrcrash:MRC_ERR_ARG', 'opts.mra', 'closed option');

% everything refused left the objects as they were, and usable
expect_close(mrc_mra_get(m, 'c0a'), 2100, 0, 0, 'c0a after refusals');
spring = mrc_net_add_spring(net, car, barrier, 1e5);
mrc_net_finalize(net);
r = mrc_sim_run(net, 't_end', 0.01);
expect_close(spring, 1, 0, 0, 'first element after refused ones');
expect_close(r.v(1, car), 10, 0, 0, 'initial velocity after refusals');
printf('test_errors: ok\n');
end
