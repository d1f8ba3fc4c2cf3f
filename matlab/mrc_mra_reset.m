function mrc_mra_reset(varargin)
% MRC_MRA_RESET  y = z = 0, u = commanded voltage; time, stroke, rate and absorbed energy to 0.
%   Usage: mrc_mra_reset(mra)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_reset', varargin{:});
end
