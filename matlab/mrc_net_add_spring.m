function elem = mrc_net_add_spring(varargin)
% MRC_NET_ADD_SPRING  Spring f = K*(d - D0) (N/m, m; D0 default 0) from node A (vehicle side) to
%   node B (barrier side); d = x_a - x_b is its compression. Returns its number (from 1).
%   Usage: elem = mrc_net_add_spring(net, a, b, k, d0)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
elem = mrcrash_mex('net_add_spring', varargin{:});
end
