# Host tools: model CLI, gain-table generator, runners, benchmarks.
add_subdirectory(cli)  # shared by every tool's main, repetita-ctrl and repetita-sim included
add_subdirectory(model_cli)
add_subdirectory(gaingen)
add_subdirectory(bench)
add_subdirectory(sil)
add_subdirectory(pil)
add_subdirectory(faults)
