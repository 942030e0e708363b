pub mod bench;
pub mod faults;
pub mod generate;
pub mod run;
pub mod serve;
