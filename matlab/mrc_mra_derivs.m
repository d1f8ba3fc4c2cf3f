function dstate = mrc_mra_derivs(varargin)
% MRC_MRA_DERIVS  [ydot; zdot; udot] by eqs 2, 3 and 7 at (D, DDOT), for a host that integrates
%   the device state in its own solver (model exchange). STATE as in mrc_mra_force.
%   Usage: dstate = mrc_mra_derivs(mra, d, ddot, state)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
dstate = mrcrash_mex('mra_derivs', varargin{:});
end
