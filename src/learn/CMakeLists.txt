# clearbag_learn: data sets, preprocessing, augmentations, networks, training, metrics, learned
# planners. LibTorch stays inside this module: public headers never include torch (the model is
# behind a pimpl), so the CLI and other modules do not pay LibTorch's compile cost.
find_package(Torch REQUIRED)

add_library(clearbag_learn
  config.cpp
  preprocess.cpp
  augment.cpp
  metrics.cpp
  plots.cpp
  nets.cpp
  model.cpp
  model_file.cpp
  trainer.cpp
  evaluate.cpp
  learned_planner.cpp
  edge_angle.cpp
)
add_library(clearbag::learn ALIAS clearbag_learn)
target_link_libraries(clearbag_learn PUBLIC clearbag_io PRIVATE ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(clearbag_learn PRIVATE ${TORCH_CXX_FLAGS})
target_compile_definitions(clearbag_learn PRIVATE
  CLEARBAG_REAL_DATA_DIR_DEFAULT="${CLEARBAG_REAL_DATA_DIR}"
  CLEARBAG_SHIPPED_MODEL="${PROJECT_SOURCE_DIR}/models/heatmap_sim.cbm")
clearbag_warnings(clearbag_learn)
