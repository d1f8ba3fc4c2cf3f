function value = mrc_net_get_mra_param(varargin)
% MRC_NET_GET_MRA_PARAM  A parameter of an MRA element's devices.
%   Usage: value = mrc_net_get_mra_param(net, elem, name)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
value = mrcrash_mex('net_get_mra_param', varargin{:});
end
