function state = mrc_mra_get_state(varargin)
% MRC_MRA_GET_STATE  The internal state [y; z; u] (m, m, V).
%   Usage: state = mrc_mra_get_state(mra)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
state = mrcrash_mex('mra_get_state', varargin{:});
end
