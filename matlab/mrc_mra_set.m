function mrc_mra_set(varargin)
% MRC_MRA_SET  Sets parameter NAME ('c0a', 'c0b', 'c1a', 'c1b', 'alpha_a', 'alpha_b', 'k0', 'k1',
%   'x0', 'gamma', 'beta', 'a', 'n', 'eta'; SI units, see mrcrash.h) to VALUE. A value outside
%   the parameter's physical range raises mrcrash:MRC_ERR_VALUE and leaves the device unchanged.
%   Usage: mrc_mra_set(mra, name, value)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_set', varargin{:});
end
