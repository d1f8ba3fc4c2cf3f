function opts = mrc_options(varargin)
% MRC_OPTIONS  An options struct from a struct and/or name-value pairs.
%   opts = mrc_options(s, 'name', value, ...) returns struct S (or an empty struct when the
%   first argument is a name) with the named fields set. mrc_model_build and mrc_sim_run accept
%   their options either way; unknown or NaN options are refused there, by name.
opts = struct();
args = varargin;
if ~isempty(args) && isstruct(args{1})
  opts = args{1};
  args = args(2:end);
end
if mod(numel(args), 2) ~= 0
  error('mrcrash:MRC_ERR_ARG', 'mrc_options: options must come as name-value pairs');
end
for k = 1:2:numel(args)
  if ~ischar(args{k})
    error('mrcrash:MRC_ERR_ARG', 'mrc_options: argument %d must be an option name', k);
  end
  opts.(args{k}) = args{k + 1};
end
end
