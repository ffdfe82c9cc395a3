# Script mode (cmake -P), run at every build: writes OUT, a source file naming the commit being
# built (with "-dirty" when tracked files have uncommitted changes), and rewrites it only when that
# changed, so that only it recompiles. Result files carry it as provenance.
# Inputs: GIT (the git executable, may be empty), SRC (the source tree), OUT.
set(commit "unknown")
if(GIT)
  execute_process(COMMAND "${GIT}" rev-parse --short=12 HEAD WORKING_DIRECTORY "${SRC}"
                  OUTPUT_VARIABLE head OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND head)
    set(commit "${head}")
    execute_process(COMMAND "${GIT}" status --porcelain --untracked-files=no WORKING_DIRECTORY "${SRC}"
                    OUTPUT_VARIABLE changes ERROR_QUIET RESULT_VARIABLE rc)
    if(rc EQUAL 0 AND changes)
      set(commit "${commit}-dirty")
    endif()
  endif()
endif()
string(CONFIGURE [=[
// Generated at build time by cmake/git_commit.cmake: do not edit.
namespace dynchan::io::detail {
const char* git_commit() { return "@commit@"; }
}  // namespace dynchan::io::detail
]=] content @ONLY)
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL content)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${content}")
