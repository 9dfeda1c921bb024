# col_actors_noise: exploration noise for the actors (one implementation per file).
add_library(col_actors_noise STATIC noise/gaussian.cc noise/ornstein_uhlenbeck.cc)
target_link_libraries(col_actors_noise PUBLIC col_base)
col_warnings(col_actors_noise)
