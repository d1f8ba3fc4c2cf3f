function mrc_mra_set_voltage(varargin)
% MRC_MRA_SET_VOLTAGE  Commanded voltage (V, >= 0); the filtered voltage u follows it through eq 7.
%   Usage: mrc_mra_set_voltage(mra, volts)
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mrcrash_mex('mra_set_voltage', varargin{:});
end
