# The Python client (client/python) against a real graspd.
#
# As a package: python_package_install makes a fresh virtual environment in the build folder
# (--system-site-packages, for Debian's grpcio, protobuf and numpy) and pip-installs
# client/python into it (--no-build-isolation --no-index: Debian's setuptools and wheel, no
# package index; the stubs are generated from proto/ by the package's build). The fixture
# python_package then runs, with the environment's python and nothing on PYTHONPATH:
# python_client_test (unittest, also runs the example), python_tls_test and python_package_test
# (numpy meshes and results, validation, the installed stubs against proto/, the sdist).
#
# From the source tree (client/python and the CMake build's stubs on PYTHONPATH, as
# scripts/container-test.sh and compose-test.sh run the example): python_example_test
# (examples/plan_grasp.py on spot). The stubs are built by ALL (graspd_python_stubs); the
# fixture python_client_stubs fails at once, with the reason, when they or the grpc module
# cannot be imported, and the example test then does not run.
if(TARGET graspd_python_stubs)
  set(GRASPD_PYTHON /usr/bin/python3)
  get_target_property(graspd_python_stubs_dir graspd_python_stubs GRASPD_PYTHON_STUBS_DIR)
  set(graspd_python_client_dir ${PROJECT_SOURCE_DIR}/client/python)
  set(graspd_python_env "PYTHONPATH=${graspd_python_stubs_dir}:${graspd_python_client_dir}")
  set(graspd_python_venv ${CMAKE_BINARY_DIR}/client/python/venv)
  set(graspd_venv_python ${graspd_python_venv}/bin/python)
  # What the package tests need to know: protoc, to compare the installed stubs with proto/.
  set(graspd_package_env "GRASPD_PROTOC=${GRASPD_PROTOC}"
    "GRASPD_GRPC_PYTHON_PLUGIN=${GRASPD_GRPC_PYTHON_PLUGIN}"
    "GRASPD_PYTHON_VENV=${graspd_python_venv}")

  add_test(NAME python_package_install
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_python_package.sh ${graspd_python_venv}
      ${GRASPD_PYTHON})
  set_tests_properties(python_package_install PROPERTIES LABELS integration
    FIXTURES_SETUP python_package TIMEOUT 300 RESOURCE_LOCK python_package_build)

  add_test(NAME python_client_test
    COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> --
      ${graspd_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/python_client_test.py)
  set_tests_properties(python_client_test PROPERTIES LABELS integration
    FIXTURES_REQUIRED python_package TIMEOUT 120)

  # The client over TLS with a bearer token (certificates made at test time).
  add_test(NAME python_tls_test
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/with_tls_server.sh $<TARGET_FILE:graspd> --
      ${graspd_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/python_tls_test.py)
  set_tests_properties(python_tls_test PROPERTIES LABELS integration
    FIXTURES_REQUIRED python_package TIMEOUT 120)

  # numpy in and out, validation, what the package installed (builds an sdist too, in-tree
  # like the install, hence the lock).
  add_test(NAME python_package_test
    COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> --
      ${graspd_venv_python} ${CMAKE_CURRENT_SOURCE_DIR}/python_package_test.py)
  set_tests_properties(python_package_test PROPERTIES LABELS integration
    ENVIRONMENT "${graspd_package_env}" FIXTURES_REQUIRED python_package TIMEOUT 300
    RESOURCE_LOCK python_package_build)

  add_test(NAME python_client_stubs
    COMMAND ${GRASPD_PYTHON} -c "import grpc, graspd_client, graspd.v1.graspd_pb2_grpc, health_pb2_grpc")
  set_tests_properties(python_client_stubs PROPERTIES LABELS integration
    ENVIRONMENT "${graspd_python_env}" FIXTURES_SETUP python_client TIMEOUT 30)

  # The expected output: the upload line, one line per level of each of the 2 runs (runs may
  # interleave), then the best grasp. PASS_REGULAR_EXPRESSION ignores the exit status, so
  # FAIL_REGULAR_EXPRESSION looks for the log header that with_server.sh prints exactly when
  # the example or the server failed.
  string(CONCAT graspd_level_line
    "run [01] level [0-4]/4  faces +[0-9]+  grasp \\[[0-9]+ [0-9]+ [0-9]+\\]  "
    "Q [0-9.]+  R [0-9.]+  theta [-+][0-9.]+  [a-z ]*force-closed\n")
  string(REPEAT "${graspd_level_line}" 10 graspd_level_lines)
  add_test(NAME python_example_test
    COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> --
      ${GRASPD_PYTHON} ${graspd_python_client_dir}/examples/plan_grasp.py
      ${PROJECT_SOURCE_DIR}/tests/data/meshes/spot.obj --restarts 2 --seed 3 --r 0.3)
  set_tests_properties(python_example_test PROPERTIES LABELS integration
    ENVIRONMENT "${graspd_python_env}" FIXTURES_REQUIRED python_client TIMEOUT 120
    PASS_REGULAR_EXPRESSION
      "^mesh [^\n]*: id [0-9a-f]+, 5856 faces[^\n]*\n${graspd_level_lines}best run [01]: faces "
    FAIL_REGULAR_EXPRESSION "--- graspd log ---")
endif()

# examples/plan_arrays.py on its ellipsoid, with the installed package: the arrays' shapes, the
# best grasp, the three contacts in each frame and the midpoint check (which exits 1 on failure).
if(TARGET graspd_python_stubs)
  add_test(NAME python_arrays_example_test
    COMMAND ${GRASPD_WITH_SERVER} $<TARGET_FILE:graspd> --
      ${graspd_venv_python} ${graspd_python_client_dir}/examples/plan_arrays.py --seed 1)
  string(CONCAT graspd_row_line "\n ?\\[?\\[ *-?[0-9.]+ +-?[0-9.]+ +-?[0-9.]+ *\\]\\]?")
  string(REPEAT "${graspd_row_line}" 3 graspd_rows)
  set_tests_properties(python_arrays_example_test PROPERTIES LABELS integration
    FIXTURES_REQUIRED python_package TIMEOUT 120
    PASS_REGULAR_EXPRESSION
      "^mesh: vertices \\(762, 3\\) float64, faces \\(1520, 3\\) int64\nmesh id [0-9a-f]+ \\(uploaded\\)\nbest grasp: faces \\[[0-9]+, [0-9]+, [0-9]+\\]  Q [0-9.]+  R [0-9.]+  reachable  force-closed\ncontacts \\(mesh frame and unit\\):${graspd_rows}\ncontacts \\(normalised frame\\):${graspd_rows}\ninward normals:${graspd_rows}\nlargest distance of a contact from its face's midpoint: [0-9.e+-]+\n$"
    FAIL_REGULAR_EXPRESSION "--- graspd log ---")
endif()
