# The offline chain (simulate, identify, compensate, score) shared by magtensor-eval and tests.
add_library(magtensor_evaluation src/evaluation.cpp src/floor.cpp src/tolles_lawson.cpp
            src/reradiation.cpp)
target_include_directories(magtensor_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(magtensor_evaluation PUBLIC magtensor_identification magtensor_localisation magtensor_scenario magtensor_core)
