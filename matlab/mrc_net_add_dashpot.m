function elem = mrc_net_add_dashpot(varargin)
% MRC_NET_ADD_DASHPOT  Dashpot f = C*ddot (N s/m) from node A to node B. Returns its number (from 1).
%   Usage: elem = mrc_net_add_dashpot(net, a, b, c)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
elem = mrcrash_mex('net_add_dashpot', varargin{:});
end
