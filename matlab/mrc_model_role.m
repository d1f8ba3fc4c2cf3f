function id = mrc_model_role(varargin)
% MRC_MODEL_ROLE  Number (from 1) of the node or element playing ROLE ('occupant', 'front',
%   'barrier', 'mra', 'series') in MODEL (a name from mrc_model_names).
%   Usage: id = mrc_model_role(model, role)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
id = mrcrash_mex('model_role', varargin{:});
end
