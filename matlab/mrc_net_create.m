function net = mrc_net_create(varargin)
% MRC_NET_CREATE  A new, empty network of primitive elements. Free it with mrc_net_free.
%   Usage: net = mrc_net_create()
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
net = mrcrash_mex('net_create', varargin{:});
end
