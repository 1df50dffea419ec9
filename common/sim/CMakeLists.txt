# Grasp simulation on the original mesh: approach, autoGrasp close, contacts (ODE), ε;
# obstacles (occupied cubes) that stop the hand.
add_library(dtgrasp_sim
  sim_model.cpp
  scene.cpp
  evaluate.cpp
  obstacles.cpp
)
add_library(dtgrasp::sim ALIAS dtgrasp_sim)
target_include_directories(dtgrasp_sim PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(dtgrasp_sim
  PUBLIC dtgrasp::hand dtgrasp::geometry dtgrasp::quality Eigen3::Eigen
  PRIVATE dtgrasp_ode Threads::Threads)
