function node = mrc_net_add_mass(varargin)
% MRC_NET_ADD_MASS  Adds a mass node of M kg starting at X0 (m, default 0) with velocity V0 (m/s,
%   default 0, positive toward the barrier); returns its number (from 1).
%   Usage: node = mrc_net_add_mass(net, m, x0, v0)  (the last 2 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
node = mrcrash_mex('net_add_mass', varargin{:});
end
