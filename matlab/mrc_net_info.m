function info = mrc_net_info(varargin)
% MRC_NET_INFO  Struct describing the network: node_kind and element_kind (cell arrays of
%   'fixed'/'mass'/'massless' and 'spring'/'dashpot'/'mra'), element_nodes (one row [a b] per
%   element) and mra_count (devices per element, 0 for non-MRA elements).
%   Usage: info = mrc_net_info(net)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
info = mrcrash_mex('net_info', varargin{:});
end
