function mrc_net_finalize(varargin)
% MRC_NET_FINALIZE  Validates the network and freezes its topology; runs need a finalised network.
%   Usage: mrc_net_finalize(net)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('net_finalize', varargin{:});
end
