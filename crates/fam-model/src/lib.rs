//! One fluidic artificial muscle. In progress.
