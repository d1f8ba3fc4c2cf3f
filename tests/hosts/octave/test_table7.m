function test_table7()
% TEST_TABLE7  matlab/examples/table7_csv.m prints exactly the consistent rows and header of
%   `table7 --csv`, and its values equal the C helpers' (table7_values, full precision) to 1e-12
%   relative.
out = evalc('rows = table7_csv();');
[status, c_csv] = system(['"' getenv('MRCRASH_TABLE7') '" --csv']);
if status ~= 0
  error('test:table7', 'table7 --csv failed with status %d', status);
end
c_lines = strsplit(strtrim(c_csv), "\n");
keep = cellfun(@(l) isempty(strfind(l, ',as_published,')), c_lines);
want = strjoin(c_lines(keep), "\n");
got = strtrim(out);
if ~strcmp(got, want)
  g = strsplit(got, "\n");
  for k = 1:min(numel(g), sum(keep))
    w = c_lines(keep);
    if ~strcmp(g{k}, w{k})
      error('test:table7', 'line %d differs:\n  octave: %s\n  C:      %s', k, g{k}, w{k});
    end
  end
  error('test:table7', 'octave printed %d lines, table7 --csv %d consistent lines', numel(g), sum(keep));
end
[status, full] = system(['"' getenv('MRCRASH_TABLE7_VALUES') '"']);
if status ~= 0
  error('test:table7', 'table7_values failed with status %d', status);
end
ref = strsplit(strtrim(full), "\n");
if numel(ref) ~= numel(rows)
  error('test:table7', '%d reference values for %d rows', numel(ref), numel(rows));
end
for k = 1:numel(rows)
  f = strsplit(ref{k}, ',', 'CollapseDelimiters', false);
  if ~strcmp(f{1}, rows(k).model) || str2double(f{2}) ~= rows(k).kmh || ~strcmp(f{3}, rows(k).quantity)
    error('test:table7', 'row %d is %s %g %s, reference %s', k, rows(k).model, rows(k).kmh, ...
          rows(k).quantity, ref{k});
  end
  expect_close(rows(k).computed, str2double(f{4}), 1e-12, 0, ...
               sprintf('%s %s at %g km/h', rows(k).model, rows(k).quantity, rows(k).kmh));
end
printf('test_table7: ok (%d rows)\n', numel(rows));
end
