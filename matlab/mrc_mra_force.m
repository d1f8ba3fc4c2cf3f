function F = mrc_mra_force(varargin)
% MRC_MRA_FORCE  Force F (N) at stroke D (m) and stroke rate DDOT (m/s), eqs 1-2, from the
%   device's own state, or from STATE = [y z u] when given. Nothing is modified.
%   Usage: F = mrc_mra_force(mra, d, ddot, state)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
F = mrcrash_mex('mra_force', varargin{:});
end
