function node = mrc_net_add_fixed(varargin)
% MRC_NET_ADD_FIXED  Adds a fixed node at position X (m, default 0); returns its number (from 1).
%   Usage: node = mrc_net_add_fixed(net, x)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
node = mrcrash_mex('net_add_fixed', varargin{:});
end
