function mrc_net_free(varargin)
% MRC_NET_FREE  Frees the network (and any controller handles it holds).
%   Usage: mrc_net_free(net)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('net_free', varargin{:});
end
