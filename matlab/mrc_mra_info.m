function info = mrc_mra_info(varargin)
% MRC_MRA_INFO  Struct of the co-simulation state: time (s), d (m), ddot (m/s), energy (J,
%   absorbed since reset), voltage (V, commanded) and state [y; z; u].
%   Usage: info = mrc_mra_info(mra)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
info = mrcrash_mex('mra_info', varargin{:});
end
