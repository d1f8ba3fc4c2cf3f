function e = expect_error(fn, id, pattern, what)
% EXPECT_ERROR  Fails unless calling fn() raises an error with identifier ID whose message
%   matches the regular expression PATTERN; returns the error caught.
try
  fn();
catch e
  if ~strcmp(e.identifier, id) || isempty(regexp(e.message, pattern, 'once'))
    error('test:error', '%s: got error [%s] "%s", expected [%s] matching "%s"', what, e.identifier, ...
          e.message, id, pattern);
  end
  return;
end
error('test:error', '%s: no error raised, expected [%s]', what, id);
end
