function expect_close(got, want, rtol, atol, what)
% EXPECT_CLOSE  Fails (an error) unless |got - want| <= atol + rtol*|want| elementwise, printing
%   the numbers compared and their relative difference. A scalar want applies to every entry.
got = got(:);
want = want(:);
if numel(want) == 1
  want = repmat(want, size(got));
end
if numel(got) ~= numel(want)
  error('test:size', '%s: %d values, expected %d', what, numel(got), numel(want));
end
bad = ~(abs(got - want) <= atol + rtol * abs(want));
if any(bad)
  k = find(bad, 1);
  error('test:close', '%s: entry %d is %.17g, expected %.17g (relative difference %.3g, rtol %g, atol %g)', ...
        what, k, got(k), want(k), abs(got(k) - want(k)) / max(abs(want(k)), realmin), rtol, atol);
end
end
