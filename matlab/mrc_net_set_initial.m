function mrc_net_set_initial(varargin)
% MRC_NET_SET_INITIAL  Initial position X0 (m) and velocity V0 (m/s, default 0) of a node.
%   Usage: mrc_net_set_initial(net, node, x0, v0)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('net_set_initial', varargin{:});
end
