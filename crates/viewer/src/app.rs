pub fn run(_args: crate::cli::OpenArgs) -> anyhow::Result<()> { anyhow::bail!("window not built") }
