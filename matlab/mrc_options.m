function opts = mrc_options(caller, first, varargin)
% MRC_OPTIONS  Internal: an options struct from a struct and/or name-value pairs.
%   opts = mrc_options(caller, first, s, 'name', value, ...) returns struct S (or an empty struct
%   when the first option argument is a name) with the named fields set. CALLER and FIRST (the
%   position of the first option argument in the caller) name the argument in errors.
%   mrc_model_build and mrc_sim_run accept their options either way; unknown or NaN options are
%   refused by the gateway, by name.
opts = struct();
args = varargin;
pos = first;
if ~isempty(args) && isstruct(args{1})
  opts = args{1};
  args = args(2:end);
  pos = pos + 1;
end
for k = 1:2:numel(args)
  if ~ischar(args{k}) || k == numel(args)
    error('mrcrash:MRC_ERR_ARG', ['%s: argument %d (opts) must be a struct of options or ' ...
          'name-value pairs'], caller, pos + k - 1);
  end
  opts.(args{k}) = args{k + 1};
end
end
