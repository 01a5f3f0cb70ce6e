# Command-line tools: thin layers that parse arguments, call the libraries and print.
add_executable(lfo-sim lfo-sim/main.cpp)
target_link_libraries(lfo-sim PRIVATE lfo::run CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus Threads::Threads
                      lfo_warnings lfo_version)
install(TARGETS lfo-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_executable(lfo-model lfo-model/main.cpp)
target_link_libraries(lfo-model PRIVATE lfo::run lfo::model CLI11::CLI11 nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus lfo_warnings lfo_version)
install(TARGETS lfo-model RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
lfo_enable_ipo(lfo-sim)
lfo_enable_ipo(lfo-model)
