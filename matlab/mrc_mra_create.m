function mra = mrc_mra_create(varargin)
% MRC_MRA_CREATE  A new MRA device (Spencer's modified Bouc-Wen model) with the paper's Table 2
%   parameters, commanded voltage 0 V and reset state. Free it with mrc_mra_free.
%   Usage: mra = mrc_mra_create()
%   Errors are MATLAB errors with identifiers mrcrash:<STATUS_NAME> (see docs/hosts.md).
mra = mrcrash_mex('mra_create', varargin{:});
end
