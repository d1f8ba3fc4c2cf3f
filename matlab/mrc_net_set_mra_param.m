function mrc_net_set_mra_param(varargin)
% MRC_NET_SET_MRA_PARAM  A parameter of every device of an MRA element (names as in mrc_mra_set).
%   Usage: mrc_net_set_mra_param(net, elem, name, value)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('net_set_mra_param', varargin{:});
end
