function names = mrc_model_names(varargin)
% MRC_MODEL_NAMES  Cell array of the eight models' names, '1dof_base' ... '2dof_extended_m2'.
%   Usage: names = mrc_model_names()
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
names = mrcrash_mex('model_names', varargin{:});
end
