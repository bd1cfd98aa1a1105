# The sweep tooling (scripts/sweep.py): its table reader against hand-computed eval.json contents, and one tiny
# site x one seed through the real command (simulate -> build -> eval, clean and with the noise protocol), its table
# checked against the eval.json files it made, and the verification's order replayed from them (verify_replay.py
# --check: the engine's rule, written again in Python, picks the engine's answer); a second engine variant reuses
# the cached survey and store.
add_test(NAME sweep_table_reader
  COMMAND ${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_table.py ${PROJECT_SOURCE_DIR}/scripts)
set_tests_properties(sweep_table_reader PROPERTIES LABELS sweep)

set(_sweep_out ${CMAKE_CURRENT_BINARY_DIR}/sweep_tiny)
set(_sweep ${RADIOMAP_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/sweep.py --radiomap $<TARGET_FILE:radiomap>
    --sites ${CMAKE_CURRENT_SOURCE_DIR}/tiny_site.json --seeds 1 --lidar-stride 5 --eval-stride 1 --out ${_sweep_out})
string(REPLACE ";" " " _sweep_sh "${_sweep}")
add_test(NAME sweep_tiny_run
  COMMAND sh -c "rm -rf ${_sweep_out} && ${_sweep_sh} > ${_sweep_out}.md && \
${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_tiny.py ${_sweep_out}/default && \
${RADIOMAP_PYTHON3} ${PROJECT_SOURCE_DIR}/scripts/verify_replay.py --check ${_sweep_out} && \
${_sweep_sh} --eval-args=--no-verification --label nover > /dev/null 2> ${_sweep_out}.nover.log && \
grep -q 'simulate cached' ${_sweep_out}.nover.log && grep -q 'build cached' ${_sweep_out}.nover.log && \
${RADIOMAP_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_tiny.py ${_sweep_out}/nover --selection-equals-fused")
set_tests_properties(sweep_tiny_run PROPERTIES LABELS sweep TIMEOUT 300)
