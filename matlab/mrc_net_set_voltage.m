function mrc_net_set_voltage(varargin)
% MRC_NET_SET_VOLTAGE  Commanded voltage of an MRA element: a constant, a schedule or a controller.
%   mrc_net_set_voltage(net, elem, volts)    constant voltage (V, >= 0);
%   mrc_net_set_voltage(net, elem, [t v])    piecewise linear through the points (two columns,
%                                            t strictly increasing, held before and after);
%   mrc_net_set_voltage(net, elem, fn)       a controller: volts = fn(t, x, v) is called during a
%                                            run with the time (s) and column vectors of every
%                                            node's position (m) and velocity (m/s), in node
%                                            order; it must return one real number >= 0.
%   The voltage enters through the filter of eq 7. An error inside a controller ends the run with
%   mrcrash:MRC_ERR_CALLBACK and the controller's message.
mrcrash_mex('net_set_voltage', varargin{:});
end
