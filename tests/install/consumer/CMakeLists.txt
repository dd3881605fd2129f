# A project outside Emotune that uses an installed Emotune through find_package.
cmake_minimum_required(VERSION 3.22)
project(EmotuneConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(Emotune 0.1 REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE Emotune::emotune_face Emotune::emotune_motion)
