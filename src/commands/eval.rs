use anyhow::Result;
use std::path::Path;
pub fn run(_robot: &Path, _state: &Path) -> Result<()> {
    todo!()
}
