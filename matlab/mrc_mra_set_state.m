function mrc_mra_set_state(varargin)
% MRC_MRA_SET_STATE  Sets the internal state [y z u] (m, m, V).
%   Usage: mrc_mra_set_state(mra, state)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_set_state', varargin{:});
end
