# Gain tables generated at build time from the controller configurations here
# (cmake/RepetitaGainTable.cmake): the paper's 95 % (Simulations 1-3) and 70 %
# (Simulation 4) nominal models.
repetita_add_gain_table(NAME paper_95 CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/paper-95.toml)
repetita_add_gain_table(NAME paper_70 CONFIG ${CMAKE_CURRENT_SOURCE_DIR}/paper-70.toml)
