//! Collects several `syn::Error`s so that one expansion reports every mistake at once.

use core::fmt::Display;
use proc_macro2::TokenStream;
use quote::ToTokens;

/// An accumulator of spanned errors, combined into one `syn::Error` at the end.
#[derive(Default)]
pub struct Errors {
    first: Option<syn::Error>,
    count: usize,
}

impl Errors {
    /// Adds an error.
    pub fn push(&mut self, e: syn::Error) {
        self.count += e.clone().into_iter().count();
        match &mut self.first {
            Some(first) => first.combine(e),
            None => self.first = Some(e),
        }
    }

    /// Adds an error spanned on the user's tokens.
    pub fn spanned<T: ToTokens>(&mut self, tokens: T, message: impl Display) {
        self.push(syn::Error::new_spanned(tokens, message));
    }

    /// Adds an error spanned on the user's tokens and sets `flag`.
    pub fn spanned_then<T: ToTokens>(&mut self, flag: &mut bool, tokens: T, message: impl Display) {
        *flag = true;
        self.spanned(tokens, message);
    }

    /// Adds an error at a span.
    pub fn at(&mut self, span: proc_macro2::Span, message: impl Display) {
        self.push(syn::Error::new(span, message));
    }

    /// How many errors were collected.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Whether no error was collected.
    pub fn is_empty(&self) -> bool {
        self.first.is_none()
    }

    /// `Ok` when no error was collected, else all of them combined.
    pub fn finish(self) -> syn::Result<()> {
        match self.first {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The collected errors as `compile_error!` tokens (empty when there are none).
    pub fn to_compile_errors(&self) -> TokenStream {
        self.first
            .as_ref()
            .map(|e| e.to_compile_error())
            .unwrap_or_default()
    }
}
