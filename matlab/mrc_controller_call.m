function [volts, err] = mrc_controller_call(fn, t, x, v)
% MRC_CONTROLLER_CALL  Internal: calls a voltage controller for the MEX gateway.
%   [volts, err] = mrc_controller_call(fn, t, x, v) returns fn(t, x, v) and an empty err, or
%   volts = [] and the text of the error fn raised ('identifier: message'). The gateway calls
%   controllers through this function so that an error inside one ends the crash run with that
%   error's text, in MATLAB and in Octave alike. Not meant to be called directly.
err = '';
try
  volts = fn(t, x, v);
catch e
  volts = [];
  if isempty(e.identifier)
    err = e.message;
  else
    err = [e.identifier ': ' e.message];
  end
end
end
