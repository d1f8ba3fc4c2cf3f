function F = mrc_mra_advance(varargin)
% MRC_MRA_ADVANCE  Co-simulation: advances the device over successive host steps of DT (s) each,
%   the stroke reaching D(k) (m) with rate DDOT(k) (m/s) at the end of step k; F(k) is the force
%   (N) at that end. D and DDOT are vectors of equal length (scalars for one step). A failing step
%   raises its error naming the step; the steps before it stay taken.
%   Usage: F = mrc_mra_advance(mra, dt, d, ddot)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
F = mrcrash_mex('mra_advance', varargin{:});
end
