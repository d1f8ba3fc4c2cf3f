function value = mrc_mra_get(varargin)
% MRC_MRA_GET  Reads parameter NAME of the device (see mrc_mra_set for the names).
%   Usage: value = mrc_mra_get(mra, name)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
value = mrcrash_mex('mra_get', varargin{:});
end
