function test_mra()
% TEST_MRA  The MRA device through the MEX layer: parameters by name, the force against eqs 1-2
%   in closed form, co-simulation (matlab/examples/fig4.m) against the C program
%   mra_characterize --csv, and the device left usable by a refused call.
m = mrc_mra_create();
cleanup = onCleanup(@() mrc_mra_free(m));
names = mrc_mra_param_names();
expect_close(numel(names), 14, 0, 0, 'number of parameters');
expect_close(mrc_mra_get(m, 'c0a'), 2100, 0, 0, 'Table 2 c0a');
mrc_mra_set(m, 'c0a', 2500);
expect_close(mrc_mra_get(m, 'c0a'), 2500, 0, 0, 'c0a after set');
expect_error(@() mrc_mra_set(m, 'eta', 0), 'mrcrash:MRC_ERR_VALUE', 'eta', 'eta = 0 refused');
expect_close(mrc_mra_get(m, 'eta'), 190, 0, 0, 'eta unchanged by a refused set');

% Eqs 1-2 with ydot eliminated, at state (y, z, u): F = c1/(c0+c1)*(alpha*z + k0*(d - y))
% + k1*(d - x0) + c0*c1/(c0+c1)*ddot, with c0, c1, alpha affine in u (eqs 4-6).
p = struct();
for k = 1:numel(names)
  p.(names{k}) = mrc_mra_get(m, names{k});
end
s = [0.004; 0.002; 1.2];
d = 0.03;
ddot = -0.4;
c0 = p.c0a + p.c0b * s(3);
c1 = p.c1a + p.c1b * s(3);
alpha = p.alpha_a + p.alpha_b * s(3);
want = c1 / (c0 + c1) * (alpha * s(2) + p.k0 * (d - s(1))) + p.k1 * (d - p.x0) + c0 * c1 / (c0 + c1) * ddot;
expect_close(mrc_mra_force(m, d, ddot, s), want, 1e-13, 0, 'force at a given state');
mrc_mra_set_state(m, s);
expect_close(mrc_mra_force(m, d, ddot), want, 1e-13, 0, 'force at the device state');
expect_close(mrc_mra_get_state(m), s, 0, 0, 'state round trip');
dstate = mrc_mra_derivs(m, d, ddot);
expect_close(dstate(3), -p.eta * (s(3) - mrc_mra_get_voltage(m)), 1e-13, 0, 'udot, eq 7');

% Co-simulation: the Fig. 4 data equal mra_characterize's (ten digits printed there).
data = fig4('noplot');
[status, out] = system(['"' getenv('MRCRASH_MRA_CHARACTERIZE') '" --csv']);
if status ~= 0
  error('test:mra', 'mra_characterize --csv failed with status %d', status);
end
lines = strsplit(strtrim(out), "\n");
n = 0;
for k = 2:numel(lines)
  f = strsplit(lines{k}, ',', 'CollapseDelimiters', false);
  i = find([data.volts] == str2double(f{4}));
  expect_close(data(i).(f{5}), str2double(f{7}), 1e-9, 0, sprintf('%s at %s V', f{5}, f{4}));
  n = n + 1;
end
expect_close(n, 12, 0, 0, 'values compared with mra_characterize');
printf('test_mra: ok\n');
end
