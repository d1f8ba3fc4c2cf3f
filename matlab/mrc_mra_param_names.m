function names = mrc_mra_param_names(varargin)
% MRC_MRA_PARAM_NAMES  Cell array of the parameter names, in the library's key order.
%   Usage: names = mrc_mra_param_names()
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
names = mrcrash_mex('mra_param_names', varargin{:});
end
