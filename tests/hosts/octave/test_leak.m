function test_leak()
% TEST_LEAK  No leak through the MEX layer: after 10,000 create/free cycles of devices, networks
%   and models (with refused calls and runs among them), the blocks the library holds through the
%   gateway's counting allocator and the live handles are back to what they were, while the count
%   of blocks ever allocated shows the cycles did allocate.
before = mrc_alloc_count();
for i = 1:10000
  m = mrc_mra_create();
  mrc_mra_set(m, 'k1', 400 + mod(i, 7));
  try
    mrc_mra_set(m, 'c0a', -1);
  catch
  end
  net = mrc_net_create();
  b = mrc_net_add_fixed(net);
  a = mrc_net_add_mass(net, 873, 0, 9);
  mrc_net_add_mra(net, a, b, m, 2);
  if mod(i, 2) == 0
    mrc_net_finalize(net);
  end
  mrc_net_free(net);
  mrc_mra_free(m);
  model = mrc_model_build('2dof_extended_m1');
  mrc_net_free(model);
end
% runs and failed runs, fewer (each integrates)
for i = 1:200
  net = mrc_model_build('1dof_integrated', 'speed', 5 + mod(i, 3));
  r = mrc_sim_run(net, 't_end', 0.01, 'method', 'rk45_hyst'); %#ok<NASGU>
  mrc_net_set_voltage(net, 3, @(t, x, v) error('user:stop', 'stop'));
  try
    mrc_sim_run(net, 't_end', 0.01);
  catch
  end
  mrc_net_free(net);
end
after = mrc_alloc_count();
expect_close(after(1), before(1), 0, 0, 'live blocks after 10,000 cycles');
expect_close(after(3), before(3), 0, 0, 'live handles after 10,000 cycles');
if after(2) - before(2) < 40000
  error('test:leak', 'only %d blocks allocated in 10,000 cycles: the allocator does not count', after(2) - before(2));
end
% clearing the MEX file frees what is still live (mexAtExit); its handles are then refused, also
% when the reloaded file has made as many handles since (ids are not reused across loads)
clear mrcrash_mex;
m = mrc_mra_create();
net = mrc_model_build('1dof_extended');
mrc_net_set_voltage(net, 3, @(t, x, v) 1);
clear mrcrash_mex;
expect_close(mrc_alloc_count(), [0 0 0], 0, 0, 'counts of the reloaded MEX file');
fresh = mrc_mra_create();
fresh_net = mrc_model_build('1dof_extended');
expect_error(@() mrc_mra_get(m, 'c0a'), 'mrcrash:MRC_ERR_ARG', 'not a live handle', 'device after clear');
expect_error(@() mrc_net_free(net), 'mrcrash:MRC_ERR_ARG', 'not a live handle', 'network after clear');
mrc_mra_free(fresh);
mrc_net_free(fresh_net);
printf('test_leak: ok (%d blocks allocated and freed)\n', after(2) - before(2));
end
