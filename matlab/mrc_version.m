function v = mrc_version(varargin)
% MRC_VERSION  Version string of the mrcrash library linked into the MEX file, e.g. '1.0.0'.
%   Usage: v = mrc_version()
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
v = mrcrash_mex('version', varargin{:});
end
