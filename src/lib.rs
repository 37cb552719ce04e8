pub mod mesh;
pub mod pipeline;
pub mod generate;
pub mod gravity;
pub mod progress;
pub mod topology;
