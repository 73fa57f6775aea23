find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d aruco)

add_library(alight_sim_render marker_renderer.cpp plane_sampler.cpp)
# Its loops are written for the vectoriser: -O2 runs it only on loops without a remainder, and
# with trapping maths it will not compute both sides of a select (nothing here reads the
# floating-point exception flags).
set_source_files_properties(plane_sampler.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")
add_library(alight::sim_render ALIAS alight_sim_render)
target_include_directories(alight_sim_render PUBLIC ${PROJECT_SOURCE_DIR} ${OpenCV_INCLUDE_DIRS})
target_link_libraries(alight_sim_render PUBLIC alight::common ${OpenCV_LIBS} PRIVATE alight_warnings)
target_compile_options(alight_sim_render PUBLIC -Wno-deprecated-enum-enum-conversion)

# The simulated world: airframe, vehicle, sensors and scenarios (pure steps, no I/O).
add_library(alight_sim quadrotor.cpp ground_vehicle.cpp camera_sim.cpp lab_errors.cpp wind.cpp scenario.cpp world.cpp)
add_library(alight::sim ALIAS alight_sim)
target_link_libraries(alight_sim PUBLIC alight::sim_render alight::vrpn PRIVATE alight_warnings)
