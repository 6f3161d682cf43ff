# Micro-benchmarks (Google Benchmark). Not tests: run them by hand or from bench/*.sh.
add_executable(bench_contact bench_contact.cpp)
target_link_libraries(bench_contact PRIVATE sinterdem_lib benchmark::benchmark sinterdem_warnings)
add_executable(bench_necks bench_necks.cpp)
target_link_libraries(bench_necks PRIVATE sinterdem_lib benchmark::benchmark sinterdem_warnings)
add_executable(step_ab step_ab.cpp)
target_link_libraries(step_ab PRIVATE sinterdem_lib sinterdem_warnings)
