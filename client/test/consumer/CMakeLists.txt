# A project outside the IOM tree that uses the installed client the way a
# robot's code base would. Built by client_install_test.
cmake_minimum_required(VERSION 3.20)
project(iom_consumer LANGUAGES CXX)

find_package(iom 0.1 REQUIRED)
add_executable(iom_consumer main.cc)
target_link_libraries(iom_consumer PRIVATE iom::client)
