# The Node.js client (client/node) against a real graspd: node_client_test (node --test) and
# node_example_test (examples/plan_grasp.js on spot). The fixture node_client_deps fails at once,
# with the fix, when node is missing or client/node/node_modules is missing or older than
# package-lock.json (scripts/install-npm-deps.sh client/node installs it); the other two then do
# not run.
find_program(GRASPD_NODE node)
set(graspd_node_client_dir ${PROJECT_SOURCE_DIR}/client/node)

if(GRASPD_NODE)
  # A bash script without semicolons (add_test would split the argument at them).
  string(CONCAT graspd_node_check
    "d='${graspd_node_client_dir}'\n"
    "for m in @grpc/grpc-js @grpc/proto-loader\n"
    "do [[ -f \"$d/node_modules/$m/package.json\" ]] || {\n"
    "  echo \"$d/node_modules lacks $m: run scripts/install-npm-deps.sh client/node\" >&2\n"
    "  exit 1\n"
    "}\n"
    "done\n"
    "if [[ \"$d/package-lock.json\" -nt \"$d/node_modules/.package-lock.json\" ]]\n"
    "then echo \"$d/node_modules is older than package-lock.json: run scripts/install-npm-deps.sh client/node\" >&2\n"
    "  exit 1\n"
    "fi\n"
    "echo \"node $(${GRASPD_NODE} --version), client/node dependencies present\"\n")
  add_test(NAME node_client_deps COMMAND bash -c "${graspd_node_check}")
else()
  add_test(NAME node_client_deps COMMAND ${CMAKE_COMMAND} -E echo
    "node not found at configure time: install Node.js >= 18 (scripts/bootstrap.sh), then re-run cmake")
  set_tests_properties(node_client_deps PROPERTIES WILL_FAIL TRUE)
  set(GRASPD_NODE node)
endif()
set_tests_properties(node_client_deps PROPERTIES LABELS integration FIXTURES_SETUP node_client TIMEOUT 30)

add_test(NAME node_client_test
  COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> --
    ${GRASPD_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/node_client_test.js)
set_tests_properties(node_client_test PROPERTIES LABELS integration FIXTURES_REQUIRED node_client TIMEOUT 180)

# The client over TLS with a bearer token (certificates made at test time).
add_test(NAME node_tls_test
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/with_tls_server.sh $<TARGET_FILE:graspd> --
    ${GRASPD_NODE} --test ${CMAKE_CURRENT_SOURCE_DIR}/node_tls_test.js)
set_tests_properties(node_tls_test PROPERTIES LABELS integration FIXTURES_REQUIRED node_client TIMEOUT 120)

# The expected output: the upload line, one line per level of each of the 2 runs (runs may
# interleave), then the best grasp. PASS_REGULAR_EXPRESSION ignores the exit status, so
# FAIL_REGULAR_EXPRESSION looks for the log header that with_server.sh prints exactly when the
# example or the server failed.
string(CONCAT graspd_node_level_line
  "run [01] level [0-4]/4  faces +[0-9]+  grasp \\[[0-9]+ [0-9]+ [0-9]+\\]  "
  "Q [0-9.]+  R [0-9.]+  theta [-+][0-9.]+  [a-z ]*force-closed\n")
string(REPEAT "${graspd_node_level_line}" 10 graspd_node_level_lines)
add_test(NAME node_example_test
  COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> --
    ${GRASPD_NODE} ${graspd_node_client_dir}/examples/plan_grasp.js
    ${PROJECT_SOURCE_DIR}/tests/data/meshes/spot.obj --restarts 2 --seed 3 --r 0.3)
set_tests_properties(node_example_test PROPERTIES LABELS integration
  FIXTURES_REQUIRED node_client TIMEOUT 120
  PASS_REGULAR_EXPRESSION
    "^mesh [^\n]*: id [0-9a-f]+, 5856 faces[^\n]*\n${graspd_node_level_lines}best run [01]: faces [0-9]+ [0-9]+ [0-9]+  Q 0\\.[0-9]+ [^\n]* force-closed  \\(build "
  FAIL_REGULAR_EXPRESSION "--- graspd log ---")
