pub(crate) mod angle;
pub(crate) mod isometry3;
pub(crate) mod point;
pub(crate) mod pose;

#[cfg(test)]
mod tests;
