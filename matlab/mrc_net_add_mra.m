function elem = mrc_net_add_mra(varargin)
% MRC_NET_ADD_MRA  COUNT (default 1) identical MRA devices in parallel from node A to node B, each
%   a copy of device MRA (its parameters, voltage and state; MRA is not retained). Returns the
%   element's number (from 1).
%   Usage: elem = mrc_net_add_mra(net, a, b, mra, count)  (the last 1 optional)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
elem = mrcrash_mex('net_add_mra', varargin{:});
end
