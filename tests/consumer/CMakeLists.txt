# A tiny outside project: finds an installed noisevo and links its estimator library.
cmake_minimum_required(VERSION 3.22)
project(noisevo_consumer LANGUAGES CXX)
find_package(noisevo REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE noisevo::estimators)
