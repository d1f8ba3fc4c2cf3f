function node = mrc_net_add_massless(varargin)
% MRC_NET_ADD_MASSLESS  Adds a massless node starting at X0 (m, default 0); its velocity follows from
%   the force balance. Returns its number (from 1).
%   Usage: node = mrc_net_add_massless(net, x0)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
node = mrcrash_mex('net_add_massless', varargin{:});
end
