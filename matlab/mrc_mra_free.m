function mrc_mra_free(varargin)
% MRC_MRA_FREE  Frees the device. Using the handle afterwards is an error (mrcrash:MRC_ERR_ARG).
%   Usage: mrc_mra_free(mra)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_free', varargin{:});
end
