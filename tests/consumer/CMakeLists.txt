# A tiny outside project: finds an installed noisevo and links its estimator library.
cmake_minimum_required(VERSION 3.22)
project(noisevo_consumer LANGUAGES CXX)
find_package(noisevo REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE noisevo::estimators)

# An outside estimator (OpenCV's PnP) tested with noisevo::testing, as a user would test their own.
find_package(OpenCV REQUIRED COMPONENTS core calib3d)
add_executable(opencv_estimator_test opencv_estimator_test.cc)
target_include_directories(opencv_estimator_test SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(opencv_estimator_test PRIVATE noisevo::testing ${OpenCV_LIBS} GTest::gtest_main)
