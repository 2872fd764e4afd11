spatialrel_add_test(nn_layers_test layers_test.cpp)
spatialrel_add_test(nn_network_test network_test.cpp loss_optimizer_test.cpp model_file_test.cpp
                    training_test.cpp)
spatialrel_add_test(nn_bf16_test bf16_test.cpp)
spatialrel_add_test(nn_bf16_parity_test bf16_parity_test.cpp)
