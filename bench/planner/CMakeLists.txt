# planner_bench: the paper's experiment (issue 5): multilevel vs single level (Fig. 4) and
# the decomposition tree vs brute-force samplers at equal simulation budgets.
add_executable(planner_bench planner_bench.cpp bench_objects.cpp)
target_link_libraries(planner_bench PRIVATE dtgrasp::planner dtgrasp::sim dtgrasp::superquadric dtgrasp::objects
                      dtgrasp::geometry dtgrasp::hand dtgrasp::math Threads::Threads)

# threads_bench: plan with 1 thread and with N side by side (issue 12, item 3): the ratio,
# and that the plans are bitwise equal.
add_executable(threads_bench threads_bench.cpp)
target_link_libraries(threads_bench PRIVATE dtgrasp::planner dtgrasp::sim dtgrasp::superquadric dtgrasp::objects
                      dtgrasp::hand dtgrasp::math)

# descent_bench: L brackets wider than a gripper's stroke, where the root's candidates
# fail and level 2's find stable grasps (issue 8): each level's best ε over a grid.
add_executable(descent_bench descent_bench.cpp)
target_link_libraries(descent_bench PRIVATE dtgrasp::planner dtgrasp::sim dtgrasp::superquadric dtgrasp::objects
                      dtgrasp::hand dtgrasp::geometry)
