function volts = mrc_mra_get_voltage(varargin)
% MRC_MRA_GET_VOLTAGE  The commanded voltage (V).
%   Usage: volts = mrc_mra_get_voltage(mra)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
volts = mrcrash_mex('mra_get_voltage', varargin{:});
end
