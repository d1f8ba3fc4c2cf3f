function net = mrc_model_build(model, varargin)
% MRC_MODEL_BUILD  A finalised network of one of the paper's eight models.
%   net = mrc_model_build(model) with MODEL a name from mrc_model_names ('1dof_base',
%   '1dof_integrated', '1dof_extended', '2dof_base', '2dof_integrated_m1', '2dof_extended_m1',
%   '2dof_integrated_m2', '2dof_extended_m2') builds it with the library's defaults;
%   net = mrc_model_build(model, opts) or mrc_model_build(model, 'name', value, ...) sets options:
%     speed (m/s, default 35 km/h), voltage (V, 2.25), mra_count (2), u0 (V, initial filtered
%     voltage, 0), x0 (m, accumulator offset, 0.143), mra (a device handle whose parameters are
%     used), m, k2, c2 (1-DoF), m1, m2, k3, c3, k4, c4 (2-DoF structure; SI units).
%   Every node starts at x = 0 and every mass with v = speed. Node and element numbers are those
%   of mrc_model_role. Free the network with mrc_net_free. Errors: mrcrash:MRC_ERR_MODEL (unknown
%   model), mrcrash:MRC_ERR_VALUE (a NaN or out-of-range option, named), mrcrash:MRC_ERR_ARG
%   (an unknown option, named).
if nargin < 1
  error('mrcrash:MRC_ERR_ARG', 'mrc_model_build: expected (model [, opts]), got 0 arguments');
end
net = mrcrash_mex('model_build', model, mrc_options('mrc_model_build', 2, varargin{:}));
end
