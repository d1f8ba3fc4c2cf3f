function mrc_net_set_coef(varargin)
% MRC_NET_SET_COEF  k of a spring (N/m) or c of a dashpot (N s/m).
%   Usage: mrc_net_set_coef(net, elem, value)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('net_set_coef', varargin{:});
end
