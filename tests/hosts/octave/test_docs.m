function test_docs()
% TEST_DOCS  The MATLAB blocks of docs/hosts.md's section "Octave and MATLAB" run as written, from
%   the repository, and print the text block that follows each of them on the page.
page = fileread(fullfile(getenv('MRCRASH_REPO'), 'docs', 'hosts.md'));
start = strfind(page, '## Octave and MATLAB');
if isempty(start)
  error('test:docs', 'docs/hosts.md has no section "Octave and MATLAB"');
end
section = page(start(1):end);
next = regexp(section(3:end), '\n## ', 'once');
if ~isempty(next)
  section = section(1:next + 1);
end
[code, rest] = regexp(section, '```matlab\n(.*?)```', 'tokens', 'end');
if numel(code) < 2
  error('test:docs', 'expected at least two matlab blocks, found %d', numel(code));
end
here = pwd();
back = onCleanup(@() cd(here));
cd(getenv('MRCRASH_REPO'));
for k = 1:numel(code)
  text = regexp(section(rest(k):end), '```text\n(.*?)```', 'tokens', 'once');
  block = strrep(code{k}{1}, "'build/matlab'", ["'" getenv('MRCRASH_MEX_DIR') "'"]);
  out = run_block(block);
  if ~strcmp(strtrim(out), strtrim(text{1}))
    error('test:docs', 'block %d printed:\n%s\nthe page shows:\n%s', k, out, text{1});
  end
end
printf('test_docs: ok (%d blocks)\n', numel(code));
end

function out = run_block(block)
% a workspace of its own for each block
out = evalc(block);
end
