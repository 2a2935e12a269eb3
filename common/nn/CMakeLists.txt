# Neural-network layers on Eigen (forward/backward pairs), parameters, Adam, initialisers.
find_package(OpenMP REQUIRED)
add_library(srmt_nn STATIC layers.cpp conv.cpp gemm.cpp attention.cpp gru.cpp params.cpp)
target_include_directories(srmt_nn PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(srmt_nn PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX srmt_util
                      PRIVATE srmt_warnings)
