function mrc_mra_set_stroke(varargin)
% MRC_MRA_SET_STROKE  Stroke D (m) and rate DDOT (m/s) at the device's current time, the start of the
%   next host step (co-simulation).
%   Usage: mrc_mra_set_stroke(mra, d, ddot)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_set_stroke', varargin{:});
end
