function mrc_mra_set_interp(varargin)
% MRC_MRA_SET_INTERP  How mrc_mra_advance moves the stroke across a host step: 'hermite' (cubic
%   through (d, ddot) at both ends, the default) or 'linear' (constant rate).
%   Usage: mrc_mra_set_interp(mra, interp)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_set_interp', varargin{:});
end
