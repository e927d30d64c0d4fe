//! Who may connect: a shared secret ([`Token`], compared in constant time)
//! or none ([`Auth`]), and the [`Gate`] a connection passes first.

use std::path::Path;
use std::sync::Arc;

/// A shared secret read from a file (`--token FILE`). It is never printed.
#[derive(Clone)]
pub struct Token(String);

impl std::fmt::Debug for Token {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Token(..)")
    }
}

impl Token {
    /// The file's first line, without surrounding white space. A file
    /// that its group or others may read or write is refused, as ssh
    /// refuses such a key: the secret would not be one.
    pub fn read(path: &Path) -> Result<Token, String> {
        use std::os::unix::fs::PermissionsExt as _;
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read the token file {}: {e}", path.display()))?;
        let mode = std::fs::metadata(path)
            .map_err(|e| format!("cannot read the token file {}: {e}", path.display()))?
            .permissions()
            .mode();
        if mode & 0o077 != 0 {
            return Err(format!(
                "the token file {0} may be read by others (mode {1:03o}): `chmod 600 {0}` keeps the secret yours",
                path.display(),
                mode & 0o777
            ));
        }
        let secret = text.lines().next().unwrap_or("").trim();
        if secret.is_empty() {
            return Err(format!("the token file {} is empty", path.display()));
        }
        if secret.len() > 1024 || secret.chars().any(char::is_control) {
            return Err(format!(
                "the token in {} must be one line of at most 1024 printable characters",
                path.display()
            ));
        }
        Ok(Token(secret.to_string()))
    }

    /// A token from a string (for tests and the console).
    pub fn new(secret: &str) -> Token {
        Token(secret.trim().to_string())
    }

    pub fn secret(&self) -> &str {
        &self.0
    }

    /// Compares in time that does not depend on where they differ.
    pub(super) fn matches(&self, offered: &str) -> bool {
        let (a, b) = (self.0.as_bytes(), offered.as_bytes());
        let mut diff = a.len() ^ b.len();
        for (i, x) in a.iter().enumerate() {
            diff |= usize::from(x ^ b.get(i).copied().unwrap_or(0));
        }
        diff == 0
    }
}

/// Who may connect.
#[derive(Debug, Clone, Default)]
pub enum Auth {
    /// Anyone who can reach the port, which must then be a loopback one.
    #[default]
    LoopbackOnly,
    /// Anyone, on any address (`--no-auth`).
    Off,
    /// Clients whose first line is `! auth SECRET`.
    Token(Token),
}

/// What a connection must send before its lines run.
#[derive(Debug, Clone)]
pub(super) struct Gate {
    /// `! auth SECRET` first, with this secret.
    pub(super) token: Option<Arc<Token>>,
    /// In the operator's slot: `! console` next, or this refusal.
    pub(super) operator: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_token_file_others_may_read_is_refused() {
        use std::os::unix::fs::PermissionsExt as _;
        let path = std::env::temp_dir().join(format!("toonface-token-mode-{}", std::process::id()));
        std::fs::write(&path, "s3cret\n").expect("written");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o644)).expect("chmod");
        let e = Token::read(&path).expect_err("refused");
        assert!(e.contains("(mode 644): `chmod 600 "), "{e}");
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600)).expect("chmod");
        assert_eq!(Token::read(&path).expect("taken").secret(), "s3cret");
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn tokens_compare_whole() {
        let t = Token::new("s3cret\n");
        assert!(t.matches("s3cret"));
        assert!(!t.matches("s3cre"));
        assert!(!t.matches("s3cretx"));
        assert!(!t.matches(""));
        assert_eq!(format!("{t:?}"), "Token(..)");
    }
}
