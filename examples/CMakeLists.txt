# Examples of embedding EODM (docs/embedding.md).
add_subdirectory(ompl_planner)
