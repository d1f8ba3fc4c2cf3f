function copy = mrc_mra_clone(varargin)
% MRC_MRA_CLONE  A new device with the same parameters, voltage, state and history as MRA.
%   Usage: copy = mrc_mra_clone(mra)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
copy = mrcrash_mex('mra_clone', varargin{:});
end
