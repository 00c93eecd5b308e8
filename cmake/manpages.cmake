# cmake -DCILIUM=<cilium binary> -DOUT=<dir> -DGZIP=<gzip> -P manpages.cmake
# OUT/man/cilium.1.gz and cilium-<subcommand>.1.gz: each page is the tool's own --help text
# (so they never disagree), with NAME from the subcommand table; OUT/cilium.bash-completion
# completes the subcommands and, per subcommand, the options its --help names.
execute_process(COMMAND ${CILIUM} --help OUTPUT_VARIABLE top RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${CILIUM} --help failed (${rc})")
endif()
execute_process(COMMAND ${CILIUM} --version OUTPUT_VARIABLE ver)
string(REGEX MATCH "^cilium ([^\n]*)" _ "${ver}")
set(version "${CMAKE_MATCH_1}")
file(MAKE_DIRECTORY ${OUT}/man)

# roff-safe lines: backslashes as \e, a leading . or ' guarded by \&
function(roff text outvar)
  string(REPLACE "\\" "\\e" text "${text}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" text "${text}")
  set(${outvar} "${text}" PARENT_SCOPE)
endfunction()

function(page name summary body seealso)
  roff("${body}" body)
  string(TOUPPER "${name}" up)
  string(REPLACE "-" "\\-" n "${name}")
  file(WRITE ${OUT}/man/${name}.1
    ".TH ${up} 1 \"\" \"cilium ${version}\" \"User Commands\"\n"
    ".SH NAME\n${n} \\- ${summary}\n"
    ".SH DESCRIPTION\n.nf\n${body}.fi\n"
    ".SH SEE ALSO\n${seealso}\n")
  execute_process(COMMAND ${GZIP} -9nf ${OUT}/man/${name}.1 RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "gzip ${name}.1 failed")
  endif()
endfunction()

# the subcommand table: "  name   summary" lines after "subcommands:"
string(REGEX REPLACE ".*subcommands:\n" "" table "${top}")
string(REPLACE "\n" ";" lines "${table}")
set(subs "")
set(also "")
foreach(line IN LISTS lines)
  if(line MATCHES "^  ([a-z]+) +(.*)$")
    list(APPEND subs ${CMAKE_MATCH_1})
    set(sum_${CMAKE_MATCH_1} "${CMAKE_MATCH_2}")
    string(APPEND also ".BR cilium\\-${CMAKE_MATCH_1} (1)\n")
  endif()
endforeach()
page(cilium "simulator and servo host for a basally actuated robotic cilium" "${top}" "${also}")

list(JOIN subs " " sub_words)
set(completion "# bash completion for cilium (generated from its --help by cmake/manpages.cmake)\n")
string(APPEND completion "_cilium() {\n  local cur=\${COMP_WORDS[COMP_CWORD]} opts\n")
string(APPEND completion "  if [ \"\$COMP_CWORD\" -eq 1 ]; then\n")
string(APPEND completion "    COMPREPLY=(\$(compgen -W \"${sub_words} --help --version\" -- \"\$cur\"))\n    return\n  fi\n")
string(APPEND completion "  case \${COMP_WORDS[1]} in\n")
foreach(sub IN LISTS subs)
  execute_process(COMMAND ${CILIUM} ${sub} --help OUTPUT_VARIABLE help ERROR_VARIABLE help_err)
  if(NOT help)
    set(help "${help_err}")
  endif()
  page(cilium-${sub} "${sum_${sub}}" "${help}" ".BR cilium (1)")
  string(REGEX MATCHALL "--[a-z][a-z0-9-]*" opts "${help}")
  list(REMOVE_DUPLICATES opts)
  list(JOIN opts " " opts)
  string(APPEND completion "    ${sub}) opts=\"${opts}\" ;;\n")
endforeach()
string(APPEND completion "    *) opts=\"--help\" ;;\n  esac\n")
string(APPEND completion "  if [[ \$cur == -* ]]; then\n    COMPREPLY=(\$(compgen -W \"\$opts\" -- \"\$cur\"))\n")
string(APPEND completion "  else\n    COMPREPLY=(\$(compgen -f -- \"\$cur\"))\n  fi\n}\n")
string(APPEND completion "complete -o filenames -F _cilium cilium\n")
file(WRITE ${OUT}/cilium.bash-completion "${completion}")

# cilium-mpi runs `cilium sweep` over MPI ranks: its page is the sweep's help
execute_process(COMMAND ${CILIUM} sweep --help OUTPUT_VARIABLE help)
page(cilium-mpi "cilium sweep over MPI ranks (mpirun -n K cilium-mpi sweep ...)"
     "usage: mpirun -n K cilium-mpi sweep SCENE [options]\n  the points of the sweep shared between K ranks; the options are cilium sweep's:\n\n${help}"
     ".BR cilium\\-sweep (1)")
