function r = mrc_sim_run(net, varargin)
% MRC_SIM_RUN  Crash run of a finalised network; the result as a struct.
%   r = mrc_sim_run(net) integrates from the network's initial state over 1 s with the library's
%   defaults; r = mrc_sim_run(net, opts) or mrc_sim_run(net, 'name', value, ...) sets options:
%     t_end (s, 1), sample_dt (s, 1e-3; 0 stores no series), method ('rk45' default, 'rk45_hyst'
%     for networks with MRAs, 'rk4' with a fixed step h, 'rodas'), rtol (1e-6), atol (1e-9), h,
%     hmin, hmax, max_steps, peaks (cell array of peak names to locate; default all).
%   r has the sampled series as matrices of samples x nodes or samples x elements, columns in
%   node or element number order:
%     r.t (s); r.x (m), r.v (m/s), r.a (m/s^2) per node; r.d (m), r.ddot (m/s), r.force (N),
%     r.energy (J, absorbed) per element; r.mra_y, r.mra_z, r.mra_u, r.mra_voltage (NaN columns
%     for elements that are not MRAs);
%   r.peaks.<name>.value and .time (1 x nodes or 1 x elements; NaN where not located) for
%     node_max_x, node_max_abs_a, node_max_abs_v, elem_max_abs_f, elem_max_abs_d,
%     elem_max_energy, elem_max_fd: extrema located on the integrator's continuous extension;
%   r.stats (steps, accepted, rejected, rhs_calls, jacobians, lu, method_switches) and r.final_state.
%   A voltage controller (mrc_net_set_voltage with a function handle) that raises an error ends
%   the run with mrcrash:MRC_ERR_CALLBACK, its message included. The network is busy during the
%   run: a controller that calls mrcrash on it gets mrcrash:MRC_ERR_STATE.
if nargin < 1
  error('mrcrash:MRC_ERR_ARG', 'mrc_sim_run: expected (net [, opts]), got 0 arguments');
end
r = mrcrash_mex('sim_run', net, mrc_options('mrc_sim_run', 2, varargin{:}));
end
