function mrc_net_set_mass(varargin)
% MRC_NET_SET_MASS  Mass (kg, > 0) of a mass node.
%   Usage: mrc_net_set_mass(net, node, m)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('net_set_mass', varargin{:});
end
